import h5py,numpy as np,sys,os
d=sys.argv[1]; files=sorted(f for f in os.listdir(d+'/fields') if f.endswith('.h5'))
which=[int(a) for a in sys.argv[2:]] if len(sys.argv)>2 else range(len(files))
for k in which:
    f=h5py.File(d+'/fields/'+files[k]); t=f.attrs['time']
    ty=f['type'][:]; x=f['position'][:]; c=f['concentration'][:]; u=f['velocity'][:]
    fl=ty==0
    x=x[fl]; c=c[fl]; u=u[fl]
    C0=0.0045045
    nx,ny=100,12
    img=np.zeros((ny,nx)); cnt=np.zeros((ny,nx))
    ix=np.clip((x[:,0]/2.0*nx).astype(int),0,nx-1); iy=np.clip((x[:,1]/0.24*ny).astype(int),0,ny-1)
    np.add.at(img,(iy,ix),c/C0); np.add.at(cnt,(iy,ix),1)
    print('t=%.2f  heavy particles %d  max c/C0 %.3f'%(t,(c>C0/2).sum(),c.max()/C0))
    for j in range(ny-1,-1,-1):
        row=''
        for i in range(nx):
            if cnt[j,i]==0: row+=' '
            else:
                v=img[j,i]/cnt[j,i]; row+= '#' if v>0.75 else ('+' if v>0.5 else ('.' if v>0.25 else '-'))
        print(row)
    heavy=c>C0/2
    print('nose (max x of heavy):',x[heavy,0].max(), ' u at heavy max', np.abs(u[:,0]).max())
