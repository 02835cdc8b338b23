import h5py,numpy as np,sys,os
d=sys.argv[1]; files=sorted(f for f in os.listdir(d+'/fields') if f.endswith('.h5'))
for fn in files:
    f=h5py.File(d+'/fields/'+fn); t=f.attrs['time']
    ty=f['type'][:]; x=f['position'][:]; u=f['velocity'][:]
    sel=(ty==0)&(x[:,0]>1.3)&(x[:,0]<1.9)
    uu=u[sel]
    print('t=%.1f far field x in 1.3..1.9: mean u (%.2e,%.2e)  rms dev u %.2e v %.2e  max|u| %.2e'%(t,uu[:,0].mean(),uu[:,1].mean(),uu[:,0].std(),uu[:,1].std(),np.abs(uu).max()))
