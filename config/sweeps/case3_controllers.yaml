# How much a top-drive controller widens Case III's window without stick-slip:
# `drill-sim sweep case3_controllers` (laws of rig/controllers.py, each tuned by its rule).
title: "Case III (Eq. 20): top-drive speed x controller"
base: fig10a
axes:
  theta: {from: 4, to: 14, points: 21}       # rad/s, the driller's target speed
  controller: [none, soft_torque, ztorque]   # stiff_pi is `none` on the paper's ideal drive
duration: 200                 # s per point
start: steady
settling: auto
sample_rate: 1000
control_rate: 100             # Hz, the rig's publishing rate
metric: ssi
