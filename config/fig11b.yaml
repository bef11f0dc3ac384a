# Paper Fig. 11b: preset for `drill-sim run --scenario fig11b`.
figure: "11b"
case: IV
claim: >-
  Case IV, theta = 3 pi rad/s, e = 0.008, mu_r = 0.01: bit stick-slip, random collisions and loss of contact.
duration: 120  # s of simulated time
overrides:
  theta: "3*pi"
  e: 0.008
  mu_r: 0.01
