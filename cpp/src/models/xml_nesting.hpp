#pragma once
// Internal: how deep urdfdom's XML parser would recurse on a text, found without
// recursion. urdfdom parses with TinyXML 2.6.2, whose TiXmlElement::Parse calls
// itself once per nesting level (about 220 bytes of stack each): a file nested
// 50,000 deep overflows an 8 MB stack. Robot::from_urdf_string refuses files
// nested deeper than Robot::kMaxUrdfNesting before they reach the parser.

#include <string>

namespace marl_ik::detail {

/// The deepest element nesting TinyXML 2.6.2 reaches when it parses `xml`, or
/// limit + 1 as soon as it would exceed `limit`. Follows TinyXML's own grammar (not
/// the XML standard): comments, CDATA, declarations and the encoding they name,
/// unknown `<!...>` nodes, quoted and unquoted attribute values, entities and UTF-8
/// sequences are read as TinyXML reads them, and the scan ends where TinyXML's parse
/// fails (test_robot.cpp compares it with TinyXML on random documents). Exact for
/// text without a NUL byte, the only text the core scans (it refuses the rest
/// first); on other text it reads up to the first NUL, while TinyXML can step over
/// a NUL inside a UTF-8 sequence.
int xml_nesting_depth(const std::string& xml, int limit);

}  // namespace marl_ik::detail
