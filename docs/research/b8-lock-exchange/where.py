import h5py,numpy as np,sys,os
d=sys.argv[1]
files=sorted(f for f in os.listdir(d+'/fields') if f.endswith('.h5'))
for fn in files[1:]:
    f=h5py.File(d+'/fields/'+fn); t=f.attrs['time']
    ty=f['type'][:]; x=f['position'][:]; u=f['velocity'][:]; s=f['free_surface'][:]
    fl=ty==0; x=x[fl];u=u[fl]; s=s[fl]
    sp=np.linalg.norm(u,axis=1)
    idx=np.argsort(-sp)[:8]
    print('t=%.1f max|u| %.3f; top8 at:'%(t,sp.max()), ' '.join('(%.2f,%.3f%s)'%(x[i,0],x[i,1],'S' if s[i] else '') for i in idx))
    # rms in bands
    far=x[:,0]>1.0
    for lo,hi in [(0,0.03),(0.03,0.17),(0.17,0.25)]:
        b=far&(x[:,1]>=lo)&(x[:,1]<hi)
        print('   far-field y in [%.2f,%.2f): rms|u| %.4f'%(lo,hi,np.sqrt((sp[b]**2).mean())))
