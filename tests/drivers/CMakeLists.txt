# The drivers' tests, one folder per capability.
foreach(part camera can edges gpio)
  add_subdirectory(${part})
endforeach()
