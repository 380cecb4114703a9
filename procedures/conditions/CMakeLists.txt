#Test conditions every procedure can run under : load generators for `loaded`, windowed trend
#analysis for `endurance`, and the mock latency pipeline they are exercised on.
add_library(
    timerig_conditions STATIC conditions.cpp endurance.cpp load_generators.cpp mann_kendall.cpp mock_pipeline.cpp)
    target_link_libraries(timerig_conditions PUBLIC timerig_procedures)
        set_property(GLOBAL APPEND PROPERTY TIMERIG_CLI_LIBS timerig_conditions)
