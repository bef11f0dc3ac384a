# Paper Fig. 14c: preset for `drill-sim run --scenario fig14c`.
figure: "14c"
case: section5
claim: >-
  Sec. 5, theta = 8 pi/3 rad/s, mu_r = 0.3: local whirl.
duration: 60  # s of simulated time
overrides:
  theta: "8*pi/3"
  mu_r: 0.3
