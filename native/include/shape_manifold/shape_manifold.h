#pragma once
/// @file shape_manifold.h
/// (being written)
