# Project-wide warning flags, applied per target with demcal_warnings(target).
function(demcal_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
  if(DEMCAL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
