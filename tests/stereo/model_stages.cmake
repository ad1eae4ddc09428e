# SPDX-License-Identifier: Apache-2.0
# Hand-computed cases through the model's stage functions and the reference's equivalents.
if(TARGET glasses_reference AND TARGET glasses_model)
  add_executable(test_model_stages ${CMAKE_CURRENT_LIST_DIR}/model_stages_test.cpp)
  target_compile_definitions(test_model_stages PRIVATE GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_model_stages PRIVATE glasses_model glasses_reference glasses_stereo
    opencv_core opencv_imgproc GTest::gtest_main PRIVATE glasses_warnings)
  gtest_discover_tests(test_model_stages PROPERTIES LABELS reference)
endif()
