#pragma once
/// @file control_mesh.h
/// (being written)
