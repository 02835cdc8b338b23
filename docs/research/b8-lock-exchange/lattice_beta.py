import numpy as np
def W(r,h):
    q=r/h; re=2*h
    return np.where(q<2, 7/(4*np.pi*h*h)*(1-q/2)**4*(2*q+1),0)
for hr in [1.2,1.3,1.5,1.6,1.8,2.0]:
    h=hr; n=12
    I,J=np.meshgrid(np.arange(-n,n+1),np.arange(-n,n+1))
    full=W(np.hypot(I,J),h).sum()
    rows=[]
    for depth in range(4):  # particle at row 'depth' below the top row
        mask=J<=depth
        rows.append(W(np.hypot(I,J),h)[mask].sum()/full)
    print(hr, ' '.join('%.4f'%r for r in rows))
