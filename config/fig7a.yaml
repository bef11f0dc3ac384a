# Paper Fig. 7a: preset for `drill-sim run --scenario fig7a`.
figure: "7a"
case: I
claim: >-
  Case I (Eq. 17), mu_sd = 0.61: stable torsional vibration without stick-slip.
duration: 30  # s of simulated time
overrides:
  mu_sd: 0.61
