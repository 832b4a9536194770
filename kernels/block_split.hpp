#pragma once
// BlockSplit is execution (threads' ranges, their timing) and lives in
// host/openmp/block_split.hpp. This forward stays only while near_list.hpp
// still takes a split for its ranges; remove it when that file takes a
// particle range instead.
#include "../host/openmp/block_split.hpp"
