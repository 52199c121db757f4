# The browser page (docs/web.md): its own files and the dist files of its two npm libraries, copied into
# ${PROJECT_BINARY_DIR}/ui, which millkin-server serves under /ui/ (server/web_assets.cpp). That folder
# holds the page only; npm works in this directory's build folder, which is not served.
find_program(MILLKIN_NPM npm)
set(web_out ${PROJECT_BINARY_DIR}/ui)
set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)

file(GLOB_RECURSE web_sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*.html ${CMAKE_CURRENT_SOURCE_DIR}/*.css ${CMAKE_CURRENT_SOURCE_DIR}/js/*.js
     ${CMAKE_CURRENT_SOURCE_DIR}/examples.json)
set(web_outputs)
foreach(f ${web_sources})
  add_custom_command(OUTPUT ${web_out}/${f} DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${web_out}/${f})
  list(APPEND web_outputs ${web_out}/${f})
endforeach()

# The examples the submit view starts from (web/examples.json names them per process).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/examples.json examples_index)
string(REGEX MATCHALL "[A-Za-z0-9_.-]+\\.json" example_files "${examples_index}")
list(REMOVE_DUPLICATES example_files)
foreach(f ${example_files})
  add_custom_command(OUTPUT ${web_out}/examples/${f} DEPENDS ${PROJECT_SOURCE_DIR}/examples/${f}
                     COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/examples/${f} ${web_out}/examples/${f})
  list(APPEND web_outputs ${web_out}/examples/${f})
endforeach()

if(NOT MILLKIN_NPM)
  message(FATAL_ERROR "npm is needed to build the web page's libraries (bash scripts/install-deps.sh installs it); "
                      "-DMILLKIN_WEB=OFF builds without the page")
endif()
set(vendor ${web_out}/vendor)
add_custom_command(
  OUTPUT ${vendor}/uPlot.esm.js ${vendor}/uPlot.min.css ${vendor}/jsfive.mjs
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/install-web-deps.sh ${npm_dir}
  COMMAND ${CMAKE_COMMAND} -E copy ${npm_dir}/node_modules/uplot/dist/uPlot.esm.js ${vendor}/uPlot.esm.js
  COMMAND ${CMAKE_COMMAND} -E copy ${npm_dir}/node_modules/uplot/dist/uPlot.min.css ${vendor}/uPlot.min.css
  COMMAND ${CMAKE_COMMAND} -E copy ${npm_dir}/node_modules/jsfive/dist/esm/index.mjs ${vendor}/jsfive.mjs
  COMMENT "npm ci of the web page's libraries (uPlot, jsfive) and copy of their dist files")
list(APPEND web_outputs ${vendor}/uPlot.esm.js ${vendor}/uPlot.min.css ${vendor}/jsfive.mjs)

add_custom_target(millkin-web ALL DEPENDS ${web_outputs})
