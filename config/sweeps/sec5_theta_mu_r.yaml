# Stability map behind the paper's Section 5 figures (Figs. 12-15): top-drive speed x wall
# friction, `drill-sim sweep sec5_theta_mu_r`.
title: "Section 5 (full model, gravity): top-drive speed x wall friction"
base: fig12a                  # Sec. 5, mu_r = 0.3; Figs. 12a-d and 14a-d, 15 lie on this grid
axes:
  theta: {from: "5*pi/3", to: "5*pi", points: 21}   # rad/s, steps of pi/6: 5pi/3, 8pi/3,
                                                    # 4pi and 5pi (Fig. 12a-d) are points
  mu_r: [0.01, 0.15, 0.3, 0.6]                      # the paper's values (Fig. 14a-d)
duration: 600                 # s per point: at mu_r = 0.6 the whirl breaks loose after 2-4 min
start: steady
settling: auto
sample_rate: 500              # Hz, as the claim tests judge the Sec. 5 figures ...
max_samples: 300001           # ... over the whole 600 s (26 MB per point)
metric: ssi
