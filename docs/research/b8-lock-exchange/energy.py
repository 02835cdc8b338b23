import h5py,numpy as np,sys,os
d=sys.argv[1]; files=sorted(f for f in os.listdir(d+'/fields') if f.endswith('.h5'))
pe0=None
for fn in files:
    f=h5py.File(d+'/fields/'+fn); t=f.attrs['time']
    ty=f['type'][:]; x=f['position'][:]; rho=f['density'][:]; u=f['velocity'][:]
    fl=ty==0; d0=0.01
    pe=((rho[fl]-1000)*d0*d0*9.81*x[fl,1]).sum()
    ke=(0.5*rho[fl]*d0*d0*(u[fl]**2).sum(1)).sum()
    kex=(0.5*rho[fl]*d0*d0*(u[fl,0]**2)).sum()
    if pe0 is None: pe0=pe
    rel=pe0-pe
    print('t=%.1f  PE released %.4f  KE %.4f (x part %.4f)  KE/released %.3f'%(t,rel,ke,kex,ke/rel if rel>0 else 0))
