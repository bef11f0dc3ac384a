# Paper Fig. 10a: preset for `drill-sim run --scenario fig10a`.
figure: "10a"
case: III
claim: >-
  Case III (Eq. 20), theta = 5.92 rad/s: periodic with stick-slip; mean ROP equals V0 = 5.9 mm/s.
duration: 60  # s of simulated time
overrides:
  theta: 5.92
