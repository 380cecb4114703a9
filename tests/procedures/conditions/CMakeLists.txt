timerig_add_test_suite(conditions_tests
  SOURCES
    test_mann_kendall.cpp
    test_endurance.cpp
    test_load.cpp
  LIBS timerig_pipeline_latency
  LABELS conditions)

# --conditions are real or refused, through the CLI (the real bench is Aravis' in-process fake camera).
add_test(NAME "cli: --conditions loaded|endurance run for real or exit 2 naming what can"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_conditions.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR})
set_tests_properties("cli: --conditions loaded|endurance run for real or exit 2 naming what can"
                     PROPERTIES LABELS "conditions;cli;aravis" TIMEOUT 120)
