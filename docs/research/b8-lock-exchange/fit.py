import sys,numpy as np,math
gp=9.81*0.0045045045*2220/1000; s=math.sqrt(gp*0.2)
for d in sys.argv[1:]:
    T=[];X=[]
    for line in open(d+'/front.csv').readlines()[1:]:
        a=line.strip().split(',')
        if a[2]=='': continue
        T.append(float(a[0]));X.append(float(a[2]))
    T=np.array(T);X=np.array(X)
    out=[]
    for lo,hi in [(0.25,0.45),(0.5,1.2),(1.2,1.6)]:
        m=(X>=lo)&(X<=hi)
        if m.sum()<5: out.append('  n/a'); continue
        U=np.polyfit(T[m],X[m],1)[0]; out.append('%.3f'%(U/s))
    print('%-12s Fr[0.25-0.45]=%s Fr[0.5-1.2]=%s Fr[1.2-1.6]=%s  x(6)=%.3f x(12)=%.3f'%(d,out[0],out[1],out[2],X[np.argmin(abs(T-6))],X[np.argmin(abs(T-12))]))
