# marl_ik_write_big_urdfs(DIR): writes the two URDFs of issue 9 that crashed the
# process (exit 139, a stack overflow in a recursive parser) into DIR at configure
# time, so that the repository stays small (they are 0.35 and 1.2 MB):
#   deep_nesting_50000.urdf  elements nested 50,000 deep (TinyXML's recursion)
#   long_chain_10000.urdf    a valid chain of 10,000 links l0 .. l9999 (kdl_parser's)
# Both are refused now (Robot::kMaxUrdfNesting, Robot::kMaxUrdfDepth). Used by the
# fuzz replay (tests/fuzz) and the marl_ik command-line tests (tests/cpp).
function(marl_ik_write_big_urdfs dir)
  if(EXISTS "${dir}/long_chain_10000.urdf")
    return()
  endif()
  string(REPEAT "<pad>" 49999 _open)
  string(REPEAT "</pad>" 49999 _close)
  file(WRITE "${dir}/deep_nesting_50000.urdf"
       "<robot name=\"deep\">${_open}${_close}<link name=\"base\"/><link name=\"tip\"/>"
       "<joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"tip\"/></joint></robot>\n")
  set(_chain "<robot name=\"long\"><link name=\"l0\"/>")
  foreach(i RANGE 1 9999)
    math(EXPR _parent "${i} - 1")
    string(APPEND _chain "<link name=\"l${i}\"/><joint name=\"j${i}\" type=\"continuous\"><parent link=\"l${_parent}\"/>"
                         "<child link=\"l${i}\"/><origin xyz=\"0.001 0 0\"/></joint>")
  endforeach()
  file(WRITE "${dir}/long_chain_10000.urdf" "${_chain}</robot>\n")
endfunction()
