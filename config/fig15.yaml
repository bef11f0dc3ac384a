# Paper Fig. 15: preset for `drill-sim run --scenario fig15`.
figure: "15"
case: section5
claim: >-
  Sec. 5, theta = 8 pi/3 rad/s, mu_r = 0.6 (whirl speed, Fig. 15): global whirl essentially backward; jumps from random collisions.
duration: 60  # s of simulated time
overrides:
  theta: "8*pi/3"
  mu_r: 0.6
