# The drivers' tests, one folder per capability.
foreach(part camera can edges gpio pipeline)
  add_subdirectory(${part})
endforeach()
