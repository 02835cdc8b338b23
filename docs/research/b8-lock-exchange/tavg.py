import h5py,numpy as np,sys,os
d=sys.argv[1]
files=sorted(f for f in os.listdir(d+'/fields') if f.endswith('.h5'))[1:]
xb=np.arange(0,2.0001,0.05); yb=np.arange(0,0.2001,0.02)
S=np.zeros((len(xb)-1,len(yb)-1)); N=np.zeros_like(S); U=np.zeros_like(S); CC=np.zeros_like(S)
for fn in files:
    f=h5py.File(d+'/fields/'+fn)
    ty=f['type'][:]; x=f['position'][:]; p=f['pressure'][:]; u=f['velocity'][:]; c=f['concentration'][:]
    fl=ty==0
    pp=p[fl]-9810*(0.195-x[fl,1])
    ix=np.digitize(x[fl,0],xb)-1; iy=np.digitize(x[fl,1],yb)-1
    ok=(ix>=0)&(ix<len(xb)-1)&(iy>=0)&(iy<len(yb)-1)
    np.add.at(S,(ix[ok],iy[ok]),pp[ok]); np.add.at(N,(ix[ok],iy[ok]),1); np.add.at(U,(ix[ok],iy[ok]),u[fl][ok,0]); np.add.at(CC,(ix[ok],iy[ok]),c[fl][ok])
A=S/np.maximum(N,1); 
print('time-avg p - 9810(0.195-y) [Pa], rows y from top; x bins 0.05 m; * = C>C0/2')
for j in range(len(yb)-2,-1,-1):
    print('y=%.2f '%yb[j]+' '.join(('%4.0f'%A[i,j])+('*' if CC[i,j]/max(N[i,j],1)>0.00225 else ' ') for i in range(0,len(xb)-1)))
