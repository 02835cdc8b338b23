import h5py,numpy as np,sys,os
d=sys.argv[1]; ks=[int(a) for a in sys.argv[2:]]
files=sorted(f for f in os.listdir(d+'/fields') if f.endswith('.h5'))
for k in ks:
    f=h5py.File(d+'/fields/'+files[k]); t=f.attrs['time']
    ty=f['type'][:]; x=f['position'][:]; u=f['velocity'][:]; c=f['concentration'][:]
    fl=ty==0; C0=c.max()
    out=[]
    for xc in np.arange(0.02,0.6,0.04):
        s=fl&(abs(x[:,0]-xc)<0.02)
        if s.sum()==0: continue
        hv=s&(c>C0/2)
        h=hv.sum()*0.01*0.01/0.04  # area/width
        uh=u[hv,0].mean() if hv.sum() else 0
        ul=u[s&(c<=C0/2),0].mean()
        out.append('%.2f:h=%.3f u=%+.3f/%+.3f'%(xc,h,uh,ul))
    print('t=%.1f '%t+'  '.join(out))
