# Paper Fig. 9a: preset for `drill-sim run --scenario fig9a`.
figure: "9a"
case: II-lateral
claim: >-
  Case II with lateral motion, mu_r = 0.01: bit stick-slip; the pipe loses contact with random collisions.
duration: 60  # s of simulated time
overrides:
  mu_r: 0.01
