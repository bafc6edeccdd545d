#pragma once
/// @file shape_layout.h
/// (being written)
