// YamlMapReader, the strict reader behind every YAML file CMAP reads (dataset.yaml, calib.yaml,
// scenarios, peer and front-end configs): every malformed map is a Status, never a YAML throw.
#include "io/dataset_yaml.h"

#include <gtest/gtest.h>

namespace cmap {
namespace {

TEST(YamlMapReader, AnUnknownKeyIsNamed) {
  YamlMapReader r(YAML::Load("a: 1\nb: 2\n"), "section", "f.yaml");
  int a = 0;
  r.Required("a", &a);
  const Status s = r.Finish();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "f.yaml:2: unknown key 'b' in section");
  EXPECT_EQ(a, 1);
}

TEST(YamlMapReader, AKeyThatIsAListOrMapIsAnErrorNotAnException) {
  // Found by dataset_yaml_fuzz (tests/fuzz/regressions/dataset_yaml/non_scalar_key.yaml):
  // Finish() converted each key with as<std::string>(), which throws on a non-scalar key.
  for (const char* text : {"a: 1\n[1, 2]: 3\n", "a: 1\n{x: 1}: 3\n", "? [b]\n: 2\n"}) {
    YamlMapReader r(YAML::Load(text), "", "f.yaml");
    int a = 0;
    r.Optional("a", &a);
    Status s;
    ASSERT_NO_THROW(s = r.Finish()) << text;
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_NE(s.message().find("is a list or map, not a name"), std::string::npos) << s.message();
  }
}

TEST(YamlMapReader, AValueOfTheWrongFormNamesTheKey) {
  YamlMapReader r(YAML::Load("n: [1, 2]\n"), "top", "f.yaml");
  int n = 0;
  r.Required("n", &n);
  EXPECT_EQ(r.Finish().message(), "f.yaml:1: top.n has the wrong type or form");
}

}  // namespace
}  // namespace cmap
