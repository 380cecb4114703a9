# Test conditions every procedure can run under: load generators for `loaded`, windowed trend
# analysis for `endurance`, and the mock latency pipeline they are exercised on.
timerig_add_procedure(timerig_conditions
  SOURCES conditions.cpp endurance.cpp load_generators.cpp mann_kendall.cpp mock_pipeline.cpp)
