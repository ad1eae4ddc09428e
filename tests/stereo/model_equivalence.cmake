# SPDX-License-Identifier: Apache-2.0
# Model == reference, word for word: parameter sweep on random images, rectification tables,
# threshold cases of the uniqueness and left-right tests, and crops of the real scenes.
if(TARGET glasses_reference AND TARGET glasses_model)
  add_executable(test_model_equivalence ${CMAKE_CURRENT_LIST_DIR}/model_equivalence_test.cpp)
  target_compile_definitions(test_model_equivalence PRIVATE
    GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_model_equivalence PRIVATE glasses_model glasses_reference
    glasses_stereo opencv_core opencv_imgproc GTest::gtest_main PRIVATE glasses_warnings)
  gtest_discover_tests(test_model_equivalence PROPERTIES LABELS reference)

  if(TARGET opencv_imgcodecs)
    add_executable(test_model_scenes ${CMAKE_CURRENT_LIST_DIR}/model_scenes_test.cpp)
    target_compile_definitions(test_model_scenes PRIVATE GLASSES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(test_model_scenes PRIVATE glasses_model glasses_reference glasses_stereo
      opencv_core opencv_imgproc opencv_imgcodecs GTest::gtest_main PRIVATE glasses_warnings)
    gtest_discover_tests(test_model_scenes PROPERTIES LABELS reference)
  endif()
endif()
