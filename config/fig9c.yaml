# Paper Fig. 9c: preset for `drill-sim run --scenario fig9c`.
figure: "9c"
case: II-lateral
claim: >-
  Case II with lateral motion, mu_r = 0.6: pipe always in contact, stable backward whirl, periodic torsion.
duration: 60  # s of simulated time
overrides:
  mu_r: 0.6
