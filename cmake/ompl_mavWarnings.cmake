# Warnings for the project's own targets; dependencies' headers come in as system headers.
function(ompl_mav_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()
