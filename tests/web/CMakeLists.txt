# The web gateway (node --test against the real primesh-server) and the viewer in headless
# Chromium (Puppeteer; exits 77 = skipped, with a message, where Chromium is not installed).
find_program(PRIMESH_NODE node)
if(NOT PRIMESH_NODE)
  message(STATUS "node not found: the gateway and browser tests are skipped")
  return()
endif()
add_test(NAME gateway_test
         COMMAND ${PRIMESH_NODE} --test ${PROJECT_SOURCE_DIR}/deploy/gateway/test/gateway.test.mjs)
set_tests_properties(gateway_test PROPERTIES
  TIMEOUT 120
  ENVIRONMENT "PRIMESH_SERVER=$<TARGET_FILE:primesh-server>")
add_test(NAME viewer_browser_test
         COMMAND ${PRIMESH_NODE} ${PROJECT_SOURCE_DIR}/client/web/test/browser.test.mjs)
set_tests_properties(viewer_browser_test PROPERTIES
  TIMEOUT 180
  SKIP_RETURN_CODE 77
  ENVIRONMENT "PRIMESH_SERVER=$<TARGET_FILE:primesh-server>;PRIMESH_TEST_ARTIFACTS=${CMAKE_BINARY_DIR}/test-artifacts/web")
# The viewer's TypeScript, type-checked (esbuild bundles without checking types).
add_test(NAME viewer_typecheck
         COMMAND ${PRIMESH_NODE} ${PROJECT_SOURCE_DIR}/client/web/node_modules/typescript/bin/tsc
                 --noEmit -p ${PROJECT_SOURCE_DIR}/client/web)
set_tests_properties(viewer_typecheck PROPERTIES TIMEOUT 120)
