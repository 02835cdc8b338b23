import h5py,numpy as np,sys,os
d=sys.argv[1]; k=int(sys.argv[2])
files=sorted(f for f in os.listdir(d+'/fields') if f.endswith('.h5'))
f=h5py.File(d+'/fields/'+files[k]); t=f.attrs['time']
ty=f['type'][:]; x=f['position'][:]; u=f['velocity'][:]; c=f['concentration'][:]/0.0045045
fl=ty==0; x=x[fl];u=u[fl];c=c[fl]
xf=x[c>0.5,0].max()
print('t=',t,'nose',xf)
dx=0.005
x0=xf-0.25; nx=int(0.3/dx); ny=int(0.2/dx)
grid=[[' ']*nx for _ in range(ny)]
ug=np.zeros((ny,nx))
for p,cc,uu in zip(x,c,u):
    i=int((p[0]-x0)/dx); j=int(p[1]/dx)
    if 0<=i<nx and 0<=j<ny:
        grid[j][i]='#' if cc>0.5 else '.'
for j in range(ny-1,-1,-1): print(''.join(grid[j]))
# speeds of heavy near nose
s=(c>0.5)&(x[:,0]>xf-0.05)
print('mean u of heavy within 5cm of nose',u[s,0].mean(), 'n',s.sum())
s=(c>0.5)&(x[:,0]>xf-0.15)&(x[:,0]<xf-0.05)
print('mean u of heavy 5-15cm behind nose',u[s,0].mean())
