# Paper Fig. 10c: preset for `drill-sim run --scenario fig10c`.
figure: "10c"
case: III
claim: >-
  Case III (Eq. 20), theta = 7.85 rad/s: chaotic; mean ROP equals V0.
duration: 60  # s of simulated time
overrides:
  theta: 7.85
