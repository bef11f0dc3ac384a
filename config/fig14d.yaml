# Paper Fig. 14d: preset for `drill-sim run --scenario fig14d`.
figure: "14d"
case: section5
claim: >-
  Sec. 5, theta = 8 pi/3 rad/s, mu_r = 0.6: global whirl with random collisions from time to time.
duration: 60  # s of simulated time
overrides:
  theta: "8*pi/3"
  mu_r: 0.6
