# Paper Fig. 8c: preset for `drill-sim run --scenario fig8c`.
figure: "8c"
case: II
claim: >-
  Case II, no lateral motion, mu_sd = 0.7: chaotic (strange attractors in the phase space of pipe and bit).
duration: 60  # s of simulated time
overrides:
  mu_sd: 0.7
