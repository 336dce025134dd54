# BC+IB: loss = MSE + beta * MINE estimate of I(X;Z). beta > 0 compresses, beta < 0 raises I(X;Z).
name: mine
beta: 1.0e-3
hidden: 512
layers: 4
lr: 1.0e-4
ema_alpha: 0.01
