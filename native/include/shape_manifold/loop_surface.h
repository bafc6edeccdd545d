#pragma once
/// @file loop_surface.h
/// (being written)
