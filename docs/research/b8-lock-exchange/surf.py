import h5py,numpy as np,sys,os
d=sys.argv[1]; files=sorted(f for f in os.listdir(d+'/fields') if f.endswith('.h5'))
for fn in files:
    f=h5py.File(d+'/fields/'+fn); t=f.attrs['time']
    ty=f['type'][:]; x=f['position'][:]; s=f['free_surface'][:]; nd=f['number_density'][:]
    fl=ty==0
    top=x[fl,1].max()
    S=(s==1)&fl
    interior=S&(x[:,1]<0.17)
    print('t=%.1f surface %d  of which y<0.17: %d   fluid ymax %.4f  min n/n0(fluid) %.3f'%(t,S.sum(),interior.sum(),top, nd[fl].min()/nd[fl].max()))
    if interior.sum(): print('   e.g.', x[interior][:5])
