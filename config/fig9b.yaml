# Paper Fig. 9b: preset for `drill-sim run --scenario fig9b`.
figure: "9b"
case: II-lateral
claim: >-
  Case II with lateral motion, mu_r = 0.3: backward whirl of the pipe, chaotic torsion.
duration: 60  # s of simulated time
overrides:
  mu_r: 0.3
