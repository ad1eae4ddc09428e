# SPDX-License-Identifier: Apache-2.0
# OpenCV core and imgproc of the cross target (libopencv-core-dev:ARCH, libopencv-imgproc-dev:ARCH),
# as the same imported targets Debian's OpenCVConfig.cmake defines. The device build needs only
# these two modules; Debian's full configuration comes with libopencv-dev, which would pull every
# OpenCV module of the target. Used by cmake/glasses-cross.cmake and, natively, by `make demo`
# (scripts/demo.sh) when libopencv-dev is absent: its development build also takes imgcodecs,
# calib3d and videoio from their module -dev packages (scripts/deps.sh demo).
set(_glasses_cv_libdir /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE})
set(_glasses_cv_includes /usr/include/opencv4 /usr/include/${CMAKE_LIBRARY_ARCHITECTURE}/opencv4)
set(OpenCV_VERSION 4.6.0)
set(OpenCV_INCLUDE_DIRS ${_glasses_cv_includes})
set(OpenCV_LIBS "")
set(_glasses_cv_wanted ${OpenCV_FIND_COMPONENTS})
if(NOT _glasses_cv_wanted)
  set(_glasses_cv_wanted core imgproc)
endif()
# The modules' own dependencies, as in Debian's OpenCVModules.cmake (those the project uses).
set(_glasses_cv_deps_imgproc core)
set(_glasses_cv_deps_imgcodecs core imgproc)
set(_glasses_cv_deps_videoio core imgproc imgcodecs)
set(_glasses_cv_deps_calib3d core imgproc features2d flann)
set(_glasses_cv_deps_features2d core imgproc flann)
set(_glasses_cv_deps_flann core)
foreach(_glasses_cv_module IN LISTS _glasses_cv_wanted)
  set(_glasses_cv_so ${_glasses_cv_libdir}/libopencv_${_glasses_cv_module}.so.406)
  set(_glasses_cv_header /usr/include/opencv4/opencv2/${_glasses_cv_module}.hpp)
  if(NOT _glasses_cv_module MATCHES "^(core|imgproc|imgcodecs|videoio|calib3d|features2d|flann)$"
     OR NOT EXISTS ${_glasses_cv_so} OR NOT EXISTS ${_glasses_cv_header})
    set(OpenCV_FOUND FALSE)
    set(OpenCV_NOT_FOUND_MESSAGE "OpenCV module ${_glasses_cv_module} for ${CMAKE_LIBRARY_ARCHITECTURE}"
      " not found (${_glasses_cv_so}, ${_glasses_cv_header}): libopencv-${_glasses_cv_module}-dev;"
      " bash scripts/deps.sh --arch ARCH (cross: core and imgproc) or bash scripts/deps.sh demo")
    return()
  endif()
  if(NOT TARGET opencv_${_glasses_cv_module})
    add_library(opencv_${_glasses_cv_module} SHARED IMPORTED)
    set_target_properties(opencv_${_glasses_cv_module} PROPERTIES
      IMPORTED_LOCATION ${_glasses_cv_so}
      IMPORTED_SONAME libopencv_${_glasses_cv_module}.so.406
      INTERFACE_INCLUDE_DIRECTORIES "${_glasses_cv_includes}")
    set(_glasses_cv_links "")
    foreach(_glasses_cv_dep IN LISTS _glasses_cv_deps_${_glasses_cv_module})
      list(APPEND _glasses_cv_links ${_glasses_cv_libdir}/libopencv_${_glasses_cv_dep}.so.406)
    endforeach()
    if(_glasses_cv_links)
      set_property(TARGET opencv_${_glasses_cv_module} PROPERTY INTERFACE_LINK_LIBRARIES
        "${_glasses_cv_links}")
    endif()
  endif()
  list(APPEND OpenCV_LIBS opencv_${_glasses_cv_module})
endforeach()
set(OpenCV_FOUND TRUE)
