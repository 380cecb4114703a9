# `timerig demo` end to end: every step runs on the mock bench, records validate against the schema,
# the combined report links every page, and the run ends by saying where the report is.
add_test(NAME "cli: demo"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_demo.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/artifacts/demo)
set_tests_properties("cli: demo" PROPERTIES LABELS cli TIMEOUT 300)

# `timerig validate --bench`: every device section's own checks, without opening a device.
add_test(NAME "cli: validate checks every device section without opening one"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_validate.sh $<TARGET_FILE:timerig> ${CMAKE_SOURCE_DIR})
set_tests_properties("cli: validate checks every device section without opening one" PROPERTIES LABELS cli TIMEOUT 60)

# `timerig` runs `db` without the device stacks and execs timerig-bench for the rest.
add_test(NAME "cli: timerig runs db without device libraries and hands other commands to timerig-bench"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_front.sh $<TARGET_FILE:timerig> $<TARGET_FILE:timerig-bench>
                 ${CMAKE_SOURCE_DIR})
set_tests_properties("cli: timerig runs db without device libraries and hands other commands to timerig-bench"
                     PROPERTIES LABELS cli TIMEOUT 60)
