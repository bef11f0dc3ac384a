# Paper Fig. 14b: preset for `drill-sim run --scenario fig14b`.
figure: "14b"
case: section5
claim: >-
  Sec. 5, theta = 8 pi/3 rad/s, mu_r = 0.15: collisions erased, the pipe climbs the wall, no whirl.
duration: 60  # s of simulated time
overrides:
  theta: "8*pi/3"
  mu_r: 0.15
