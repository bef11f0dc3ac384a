# Stability map behind the paper's Case III figures (Fig. 10): `drill-sim sweep case3_theta_w0`.
title: "Case III (Eq. 20): top-drive speed x weight on bit"
base: fig10a                  # Case III, steady start; Figs. 10a-c differ only in theta
axes:
  theta: {from: 4, to: 14, points: 31}       # rad/s; Figs. 10a, 10c, 10b: 5.92, 7.85, 9.9
  w0: {from: 45e3, to: 105e3, points: 13}    # N; the paper's W0 = 75 kN
duration: 200                 # s per point: the oscillation takes about 70 s to settle
start: steady
settling: auto
sample_rate: 1000
metric: ssi
