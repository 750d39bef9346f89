#pragma once
// OpenCV (core, features2d, imgproc) for the descriptor stage, with the deprecated enum arithmetic in
// OpenCV 4.6's headers silenced (C++20 warns about it; nothing of ours is affected).
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-enum-enum-conversion"
#endif
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
