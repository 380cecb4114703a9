# Warnings are errors in this project's code. Third-party headers come in through imported targets,
# whose include directories CMake marks as system headers, so their warnings stay theirs.
add_compile_options(-Wall -Wextra -Werror -Wpedantic -Wshadow $<$<COMPILE_LANGUAGE:CXX>:-Wnon-virtual-dtor>
                    -Wno-missing-field-initializers)
