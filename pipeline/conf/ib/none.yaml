# Vanilla BC: no Information Bottleneck term.
name: none
beta: 0.0
