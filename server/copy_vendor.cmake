# Copies the chart library's browser files next to the status page; says what to run if absent.
foreach(f uPlot.iife.min.js uPlot.min.css)
  if(EXISTS ${SRC}/${f})
    file(COPY ${SRC}/${f} DESTINATION ${DST})
  else()
    message(WARNING "${SRC}/${f} is missing: run scripts/setup (npm ci) so that the status page can draw its charts")
  endif()
endforeach()
