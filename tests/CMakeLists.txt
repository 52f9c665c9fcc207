find_package(GTest REQUIRED)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS cpp/*.cpp)
add_executable(msnav_tests ${TEST_SOURCES})
target_link_libraries(msnav_tests PRIVATE msnav_experiment GTest::gtest GTest::gtest_main)
target_compile_definitions(msnav_tests PRIVATE MSNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                               MSNAV_BIN="$<TARGET_FILE:msnav>")
add_dependencies(msnav_tests msnav)
include(GoogleTest)
gtest_discover_tests(msnav_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit)
