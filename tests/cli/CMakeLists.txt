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
