# Paper Fig. 8a: preset for `drill-sim run --scenario fig8a`.
figure: "8a"
case: II
claim: >-
  Case II, no lateral motion, mu_sd = 0.61: periodic torsional vibration, no stick-slip; the bit oscillates more than the pipe.
duration: 60  # s of simulated time
overrides:
  mu_sd: 0.61
