timerig_add_test_suite(rig_protocol_tests
  SOURCES test_protocol.cpp
  LIBS timerig_rig_protocol
  LABELS rig)

# The shared protocol headers must compile for the MCU: freestanding, no exceptions, no RTTI.
find_program(ARM_NONE_EABI_GXX arm-none-eabi-g++)
if(ARM_NONE_EABI_GXX)
  add_test(NAME "rig_protocol: freestanding arm-none-eabi build"
           COMMAND ${ARM_NONE_EABI_GXX} -std=c++20 -ffreestanding -fno-exceptions -fno-rtti -mcpu=cortex-m4 -mthumb
                   -Wall -Wextra -Werror -Wpedantic -Wshadow -Wnon-virtual-dtor -I${PROJECT_SOURCE_DIR}
                   -c ${CMAKE_CURRENT_SOURCE_DIR}/freestanding_check.cpp -o ${CMAKE_CURRENT_BINARY_DIR}/freestanding_check.o)
  set_tests_properties("rig_protocol: freestanding arm-none-eabi build" PROPERTIES LABELS rig)
else()
  add_test(NAME "rig_protocol: freestanding arm-none-eabi build"
           COMMAND sh -c "echo 'skipped: arm-none-eabi-g++ not installed'; exit 77")
  set_tests_properties("rig_protocol: freestanding arm-none-eabi build" PROPERTIES SKIP_RETURN_CODE 77 LABELS rig)
endif()
