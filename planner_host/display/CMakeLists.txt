find_package(Boost 1.74 REQUIRED)  # Beast and Asio are header-only
find_package(Threads REQUIRED)
find_package(nlohmann_json REQUIRED)

# The page is bundled at build time (three.js + our sources -> one app.js); nothing is fetched
# when the display runs. npm only runs when package-lock.json changes.
find_program(HC_NPM npm)
find_program(HC_NODE node)
if(NOT HC_NPM OR NOT HC_NODE)
  message(FATAL_ERROR "display: node and npm (Node >= 18) are required to bundle the operator page "
                      "(three.js and esbuild from planner_host/display/web/package-lock.json). "
                      "Install Node 20 with npm, or configure with -DHC_SAFETY_ONLY=ON to skip planner_host.")
endif()
execute_process(COMMAND ${HC_NODE} --version OUTPUT_VARIABLE hc_node_version OUTPUT_STRIP_TRAILING_WHITESPACE)
string(REGEX MATCH "^v([0-9]+)" _ "${hc_node_version}")
if(NOT CMAKE_MATCH_1 OR CMAKE_MATCH_1 LESS 18)
  message(FATAL_ERROR "display: node ${hc_node_version} is too old to bundle the page; Node >= 18 is required")
endif()

set(HC_DISPLAY_WEB_ROOT ${CMAKE_BINARY_DIR}/share/hybridcell/display CACHE INTERNAL "served page files")
set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
set(web_src ${CMAKE_CURRENT_SOURCE_DIR}/web)
file(GLOB web_js CONFIGURE_DEPENDS ${web_src}/src/*.js)

add_custom_command(
  OUTPUT ${npm_dir}/node_modules/.package-lock.json
  COMMAND ${CMAKE_COMMAND} -E make_directory ${npm_dir}
  COMMAND ${CMAKE_COMMAND} -E copy ${web_src}/package.json ${web_src}/package-lock.json ${npm_dir}
  COMMAND ${HC_NPM} ci --no-audit --no-fund --loglevel=error --prefix ${npm_dir}
  DEPENDS ${web_src}/package.json ${web_src}/package-lock.json
  COMMENT "display: npm ci (three.js and esbuild, versions locked in package-lock.json)"
  VERBATIM)
add_custom_command(
  OUTPUT ${HC_DISPLAY_WEB_ROOT}/app.js
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${npm_dir}/node_modules
          ${npm_dir}/node_modules/.bin/esbuild ${web_src}/src/main.js --bundle --format=iife
          --target=es2020 --minify --log-level=warning --outfile=${HC_DISPLAY_WEB_ROOT}/app.js
  DEPENDS ${npm_dir}/node_modules/.package-lock.json ${web_js}
  COMMENT "display: bundling the operator page with esbuild"
  VERBATIM)
add_custom_command(
  OUTPUT ${HC_DISPLAY_WEB_ROOT}/index.html ${HC_DISPLAY_WEB_ROOT}/app.css
  COMMAND ${CMAKE_COMMAND} -E copy ${web_src}/index.html ${web_src}/app.css ${HC_DISPLAY_WEB_ROOT}
  DEPENDS ${web_src}/index.html ${web_src}/app.css
  VERBATIM)
add_custom_target(hc_display_web ALL
  DEPENDS ${HC_DISPLAY_WEB_ROOT}/app.js ${HC_DISPLAY_WEB_ROOT}/index.html ${HC_DISPLAY_WEB_ROOT}/app.css)

add_subdirectory(model)
add_subdirectory(button)

# hc_display: the operator page's server (HTTP + WebSocket on Boost.Beast) and the bundle.
add_library(hc_display STATIC src/file_table.cpp src/client_message.cpp
                              src/http_session.cpp src/ws_session.cpp src/display_server.cpp)
target_include_directories(hc_display PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_display PUBLIC hc_display_model hc_model Threads::Threads hc_protocol
                                 PRIVATE Boost::headers nlohmann_json::nlohmann_json)
hc_target_options(hc_display)
# GCC 12 reports -Wnull-dereference inside Asio's scheduler once it is inlined here (a system
# header, but the warning fires at the inlining site); the project's own code keeps the check.
target_compile_options(hc_display PRIVATE -Wno-null-dereference)
add_dependencies(hc_display hc_display_web)

# Demo data (jet-engine states) shared by display_demo and the browser tests.
add_library(hc_display_demo STATIC apps/demo_states.cpp)
target_include_directories(hc_display_demo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(hc_display_demo PUBLIC hc_display PRIVATE nlohmann_json::nlohmann_json)
hc_target_options(hc_display_demo)

add_executable(display_demo apps/display_demo.cpp)
target_link_libraries(display_demo PRIVATE hc_display_demo)
target_compile_definitions(display_demo PRIVATE
  HC_DEFAULT_MANIFEST="${hybridcell_SOURCE_DIR}/data/jet_engine/manifest.json")
hc_target_options(display_demo)

add_executable(display_bench apps/display_bench.cpp)
target_link_libraries(display_bench PRIVATE hc_display_demo Boost::headers nlohmann_json::nlohmann_json)
target_compile_definitions(display_bench PRIVATE
  HC_DEFAULT_MANIFEST="${hybridcell_SOURCE_DIR}/data/jet_engine/manifest.json")
hc_target_options(display_bench)
target_compile_options(display_bench PRIVATE -Wno-null-dereference)  # Asio, as in hc_display
