"""Every numeric tolerance of the test suite, in one place, each with its reason."""

# Numeric form of the model against the symbolic Lagrangian derivation: both are
# exact formulas evaluated in float64, so only round-off separates them.
MODEL_SYMBOLIC_RTOL = 1e-10
MODEL_SYMBOLIC_ATOL = 1e-9
