#pragma once
/// @file bspline_path.h
/// (being written)
