# SPDX-License-Identifier: Apache-2.0
# OpenCV's StereoSGBM (MODE_SGBM_3WAY) as the engine "sgbm": the baseline a user would pick instead.
add_library(glasses_sgbm src/sgbm_engine.cpp)
target_include_directories(glasses_sgbm PUBLIC include)
target_link_libraries(glasses_sgbm PUBLIC glasses_stereo PRIVATE opencv_calib3d opencv_core glasses_warnings)
