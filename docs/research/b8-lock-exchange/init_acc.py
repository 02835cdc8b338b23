import numpy as np
L,H,x0=2.0,0.2,0.2; g=9.81; rho0=1000.; drho=10.0
K=4000
k=np.arange(1,K+1); kx=k*np.pi/L
A=drho*g*2*np.sin(kx*x0)/(kx*L)/(kx*np.cosh(kx*H))
# grid
nx,ny=800,80
xs=(np.arange(nx)+0.5)*L/nx; ys=(np.arange(ny)+0.5)*H/ny
ax=np.zeros((ny,nx)); ay=np.zeros((ny,nx))
for j,y in enumerate(ys):
    s=np.sinh(kx*(H-y)); c=np.cosh(kx*(H-y))
    # exponent overflow guard: use ratio sinh(kx(H-y))/cosh(kx H)
    r_s=(np.exp(-kx*y)-np.exp(-kx*(2*H-y)))/(1+np.exp(-2*kx*H))
    r_c=(np.exp(-kx*y)+np.exp(-kx*(2*H-y)))/(1+np.exp(-2*kx*H))
    B=drho*g*2*np.sin(kx*x0)/(kx*L)/kx
    ax[j]=(1/rho0)*(np.sin(np.outer(xs,kx))@(B*kx*r_s))
    # a_y = -(1/rho0) dP/dy - rho' g/rho0 ; dP/dy = -A0 - sum A_k kx cos cosh(kx(H-y))
    A0=drho*g*x0/L
    dPdy=-A0-(np.cos(np.outer(xs,kx))@(B*kx*r_c))
    ay[j]=-(dPdy)/rho0-(xs<x0)*drho*g/rho0
dA=(L/nx)*(H/ny)
print('int |a|^2 dA =',(ax**2+ay**2).sum()*dA)
print('KE(t)=0.5 rho0 t^2 int|a|^2: t=0.1', 0.5*rho0*0.01*(ax**2+ay**2).sum()*dA, ' t=0.2', 0.5*rho0*0.04*(ax**2+ay**2).sum()*dA)
# bottom-row a_x near gate, and a_x profile at x=x0
i0=np.argmin(abs(xs-x0))
print('a_x at gate vs y:', [(round(ys[j],3),round(ax[j,i0],4)) for j in range(0,ny,8)])
print("g'=",drho*g/rho0)
np.savez('/tmp/b8/py/acc.npz',xs=xs,ys=ys,ax=ax,ay=ay)
