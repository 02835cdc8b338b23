import h5py,numpy as np,sys,os
d=sys.argv[1]; k=int(sys.argv[2]); xsamp=[float(a) for a in sys.argv[3:]]
files=sorted(f for f in os.listdir(d+'/fields') if f.endswith('.h5'))
f=h5py.File(d+'/fields/'+files[k]); t=f.attrs['time']
ty=f['type'][:]; x=f['position'][:]; u=f['velocity'][:]; c=f['concentration'][:]/0.0045045
fl=ty==0; x=x[fl];u=u[fl];c=c[fl]
print('t=',t)
for xs in xsamp:
    sel=np.abs(x[:,0]-xs)<0.02
    print(' x=%.2f'%xs)
    for y0 in np.arange(0.005,0.2,0.02):
        s=sel&(np.abs(x[:,1]-y0)<0.01)
        if s.sum(): print('   y=%.3f u=%+.4f v=%+.4f c=%.2f n=%d'%(y0,u[s,0].mean(),u[s,1].mean(),c[s].mean(),s.sum()))
