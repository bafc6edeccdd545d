#pragma once
/// @file shape_domain.h
/// (being written)
