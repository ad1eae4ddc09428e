# SPDX-License-Identifier: Apache-2.0
# Accuracy regression of the model on the shared real scenes (skips when the data is absent).
if(GLASSES_DEV)
  add_executable(accuracy_regression_test ${CMAKE_CURRENT_LIST_DIR}/accuracy_regression_test.cpp)
  target_link_libraries(accuracy_regression_test PRIVATE glasses_eval glasses_model glasses_stereo
    GTest::gtest_main glasses_warnings)
  gtest_discover_tests(accuracy_regression_test WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS accuracy)
endif()
