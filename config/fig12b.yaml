# Paper Fig. 12b: preset for `drill-sim run --scenario fig12b`.
figure: "12b"
case: section5
claim: >-
  Sec. 5, mu_r = 0.3, theta = 8 pi/3 rad/s: local whirl, reaching quadrants II and IV; forward and backward whirl alternate (Fig. 13b).
duration: 60  # s of simulated time
overrides:
  theta: "8*pi/3"
