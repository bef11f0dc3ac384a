# Paper Fig. 10b: preset for `drill-sim run --scenario fig10b`.
figure: "10b"
case: III
claim: >-
  Case III (Eq. 20), theta = 9.9 rad/s: periodic, no stick-slip; mean ROP equals V0.
duration: 60  # s of simulated time
overrides:
  theta: 9.9
