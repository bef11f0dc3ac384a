# Bifurcation diagram of Case III over the top-drive speed: `drill-sim sweep case3_theta`.
title: "Case III (Eq. 20): bit-speed cycle maxima against the top-drive speed"
base: fig10a
axes:
  theta: {from: 4, to: 14, points: 101}      # rad/s
duration: 300                 # s per point: settled after about 70 s, then 50+ cycles
start: steady
settling: auto
sample_rate: 1000
metric: ssi
