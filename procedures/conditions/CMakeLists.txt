# Test conditions every procedure can run under: load generators for `loaded` (competing traffic on
# a simulated pipeline's link among them), windowed trend analysis for `endurance`.
timerig_add_procedure(timerig_conditions
  SOURCES conditions.cpp endurance.cpp load_generators.cpp mann_kendall.cpp LINKS timerig_pipeline)
