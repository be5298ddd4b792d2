// The INI reader (src/config/ini.cpp): keys with their lines and notes, the
// three line endings, and every malformed line named with its line.
#include "config/ini.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "base/errors.hpp"

namespace tra::config {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseIni("f.ini", text);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Ini, KeysLinesValuesAndNotes) {
  const IniFile f = ParseIni("f.ini",
                             "# top\n"
                             "[mass]\n"
                             "# why the mass\n"
                             "# is 3 kg\n"
                             "m = 3   # trailing\n"
                             "\n"
                             "J_m=1.25\n");
  ASSERT_EQ(f.entries.size(), 2u);
  EXPECT_EQ(f.entries[0].key, "mass.m");
  EXPECT_EQ(f.entries[0].value, "3");
  EXPECT_EQ(f.entries[0].line, 5);
  EXPECT_EQ(f.entries[0].note, (std::vector<std::string>{"why the mass", "is 3 kg", "trailing"}));
  EXPECT_EQ(f.entries[1].key, "mass.J_m");
  EXPECT_EQ(f.entries[1].line, 7);
  EXPECT_TRUE(f.entries[1].note.empty()) << "the blank line ended the comment block";
  EXPECT_EQ(f.Find("mass.J_m"), &f.entries[1]);
  EXPECT_EQ(f.Find("mass.x"), nullptr);
  EXPECT_EQ(f.Where(7), "f.ini:7");
}

TEST(Ini, ASectionNoteIsTheCommentBlockBelowItsHeaderEndedByABlankLine) {
  const IniFile f = ParseIni("f.ini", "[uncertain]\n# the set\n# as a whole\n\n# this input\nmass.m = u(1,2)\n");
  ASSERT_EQ(f.section_notes.count("uncertain"), 1u);
  EXPECT_EQ(f.section_notes.at("uncertain"), (std::vector<std::string>{"the set", "as a whole"}));
  EXPECT_EQ(f.entries[0].note, std::vector<std::string>{"this input"});
  const IniFile g = ParseIni("g.ini", "[uncertain]\n# directly above\nmass.m = u(1,2)\n");
  EXPECT_EQ(g.section_notes.count("uncertain"), 0u) << "no blank line: the block is the key's note";
  EXPECT_EQ(g.entries[0].note, std::vector<std::string>{"directly above"});
}

TEST(Ini, LfCrlfAndLoneCrLineEndingsReadAlike) {
  for (const std::string eol : {"\n", "\r\n", "\r"}) {
    const IniFile f = ParseIni("f.ini", "[sim]" + eol + "t_end = 5" + eol + eol + "phi0_deg = -3" + eol);
    ASSERT_EQ(f.entries.size(), 2u) << "eol of " << eol.size() << " chars";
    EXPECT_EQ(f.entries[0].value, "5");
    EXPECT_EQ(f.entries[1].key, "sim.phi0_deg");
    EXPECT_EQ(f.entries[1].line, 4);
  }
  EXPECT_EQ(ParseIni("f.ini", "[sim]\nt_end = 5").entries.size(), 1u) << "no final line break";
}

TEST(Ini, MalformedLinesAreNamedWithTheirLine) {
  EXPECT_EQ(ErrorOf("[sim]\nt_end 5\n"), "f.ini:2: expected 'key = value' or '[section]', found 't_end 5'");
  EXPECT_EQ(ErrorOf("[sim\n"), "f.ini:1: malformed section header '[sim'");
  EXPECT_EQ(ErrorOf("[ sim ]\n"), "f.ini:1: malformed section header '[ sim ]'");
  EXPECT_EQ(ErrorOf("[]\n"), "f.ini:1: malformed section header '[]'");
  EXPECT_EQ(ErrorOf("[sim]\n = 5\n"), "f.ini:2: missing key before '='");
  EXPECT_EQ(ErrorOf("[sim]\n; a comment?\n"), "f.ini:2: expected 'key = value' or '[section]', found '; a comment?'");
  EXPECT_EQ(ErrorOf("[sim]\nt_end = 5\n[mass]\nm=1\n[sim]\nt_end = 6\n"),
            "f.ini:6: sim.t_end is given twice (first on line 2)");
  EXPECT_EQ(ErrorOf(std::string("[sim]\nt_end = 5\0junk\n", 20)), "f.ini:2: holds a NUL byte (not a text file?)");
}

TEST(Ini, ALongLineIsQuotedShort) {
  const std::string m = ErrorOf("[sim]\n" + std::string(5000, 'x') + "\n");
  EXPECT_LT(m.size(), 200u) << m;
  EXPECT_NE(m.find("f.ini:2: expected"), std::string::npos) << m;
  EXPECT_NE(m.find("..."), std::string::npos) << m;
}

TEST(Ini, ReadIniRefusesAFolderAMissingFileAndAnEndlessOne) {
  const std::string dir = ::testing::TempDir() + "/tra_ini_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  try {
    ReadIni(dir);
    ADD_FAILURE();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), dir + ": is a folder, not a study file");
  }
  EXPECT_THROW(ReadIni(dir + "/missing.ini"), UsageError);
  // /dev/zero never ends, and a FIFO without a writer would block the read for ever: both are refused
  // at once, before anything is read.
  try {
    ReadIni("/dev/zero");
    ADD_FAILURE();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/zero: is a device, not a study file");
  }
  const std::string fifo = dir + "/pipe.ini";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    ReadIni(fifo);
    ADD_FAILURE();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), fifo + ": is a FIFO (a named pipe), not a study file");
  }
  const std::string large = dir + "/large.ini";
  std::ofstream(large) << std::string(kMaxIniBytes + 1, '#');
  try {
    ReadIni(large);
    ADD_FAILURE();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), large + ": is 4194305 bytes, larger than the 4194304 bytes a study file may have");
  }
  const std::string file = dir + "/s.ini";
  std::ofstream(file) << "[sim]\nt_end = 2\n";
  EXPECT_EQ(ReadIni(file).entries.at(0).key, "sim.t_end");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tra::config
