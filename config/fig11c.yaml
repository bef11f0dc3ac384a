# Paper Fig. 11c: preset for `drill-sim run --scenario fig11c`.
figure: "11c"
case: IV
claim: >-
  Case IV, theta = 3 pi rad/s, e = 0.008, mu_r = 0.6: bit stick-slip, permanent contact and stable backward whirl.
duration: 120  # s of simulated time
overrides:
  theta: "3*pi"
  e: 0.008
  mu_r: 0.6
