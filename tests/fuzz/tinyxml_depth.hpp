#pragma once
/// \file tinyxml_depth.hpp
/// The element nesting TinyXML (urdfdom's XML parser) really reaches on a text, to
/// check the core's non-recursive scan (cpp/src/models/xml_nesting.hpp) against it:
/// in fuzz_urdf.cpp on every fuzz input and in test_robot.cpp on random documents.
/// Call it only on text the scan found no deeper than Robot::kMaxUrdfNesting:
/// TinyXML's parse recurses once per level.

#include <tinyxml.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

namespace marl_ik::testing {

/// The deepest element of TinyXML's document for `xml` (it keeps the elements it
/// opened when the parse fails later), walked without recursion.
inline int tinyxml_depth(const std::string& xml) {
  const std::string padded = xml + std::string(8, '\0');  // TinyXML may read past the end
  TiXmlDocument doc;
  doc.Parse(padded.c_str());
  int deepest = 0;
  std::vector<std::pair<const TiXmlNode*, int>> todo;
  for (const TiXmlNode* c = doc.FirstChild(); c; c = c->NextSibling()) todo.emplace_back(c, 0);
  while (!todo.empty()) {
    auto [node, depth] = todo.back();
    todo.pop_back();
    if (node->ToElement()) deepest = std::max(deepest, ++depth);
    for (const TiXmlNode* c = node->FirstChild(); c; c = c->NextSibling()) todo.emplace_back(c, depth);
  }
  return deepest;
}

}  // namespace marl_ik::testing
