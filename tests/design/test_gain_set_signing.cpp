// Signed gain sets (docs/gain-set.md "Signatures"): the design station's key
// pair, `hfc-design gains sign`, and what a vehicle holding the public key
// (hfc-fly --gain-set-key) accepts: only sets that key signed, unchanged since.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>

#include "command_runner.hpp"
#include "common/read_file.hpp"
#include "flight/gain_set_signature.hpp"
#include "flight_fixture.hpp"
#include "gain_set_edits.hpp"

namespace hfc {
namespace {

using testing::run_command;

flight::GainSetTrust trusting(const std::string& public_key_file, bool development = false) {
  flight::GainSetTrust t;
  t.public_key = flight::load_signing_public_key(public_key_file).get();
  t.development = development;
  return t;
}

int fly(const std::string& args, std::string& out) {
  FILE* p = ::popen((std::string(HFC_FLY_EXE) + " run " + args + " 2>&1").c_str(), "r");
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int st = ::pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(GainSetSignatures, OnlyASetSignedByTheTrustedKeyAndUnchangedSinceIsFlown) {
  const auto dir = testing::scratch("signing", "keys");
  const std::string station = (dir / "station").string(), other = (dir / "other").string();
  ASSERT_EQ(run_command("gains keygen --out " + station).exit_code, 0);
  ASSERT_EQ(run_command("gains keygen --out " + other).exit_code, 0);
  struct stat st {};
  ASSERT_EQ(::stat((station + ".secret.json").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);  // the secret half stays private

  const std::string unsigned_set = testing::exported_gain_set("flight_test_2d"), signed_set = (dir / "signed.json").string();
  const auto r = run_command("gains sign " + unsigned_set + " --key " + station + ".secret.json --out " + signed_set);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const flight::GainSet s = flight::load_gain_set(signed_set).get();
  const flight::GainSet u = flight::load_gain_set(unsigned_set).get();
  EXPECT_EQ(s.digest, u.digest);  // signing does not change the content
  EXPECT_EQ(flight::check_gain_set_signature(s, trusting(station + ".public.json")), "");
  EXPECT_NE(flight::check_gain_set_signature(s, trusting(other + ".public.json")).find("/signature/public_key: signed by"), std::string::npos);
  EXPECT_NE(flight::check_gain_set_signature(u, trusting(station + ".public.json")).find("/signature: the set is not signed"), std::string::npos);
  EXPECT_EQ(flight::check_gain_set_signature(u, trusting(station + ".public.json", true)), "");  // development keys
  // Changed after signing and resealed (both digests recomputed, the signature kept): refused.
  const std::string tampered = testing::edit_and_reseal(*common::read_file(signed_set), [](nlohmann::json& d) {
    d["content"]["vehicles"][1]["coordination"]["circle_speed"]["value"] = 1.4;
  });
  const flight::GainSetLoad t = flight::parse_gain_set(tampered, "tampered.json");
  ASSERT_TRUE(t) << t.error;
  EXPECT_NE(flight::check_gain_set_signature(*t, trusting(station + ".public.json")).find("/signature/value: the signature does not verify"),
            std::string::npos);

  // hfc-fly as the vehicle: the signed set flies, the unsigned one is refused, and saying nothing is a usage error.
  const std::string sc = testing::data_path("scenarios/section54_line.json"), out = (dir / "fly").string();
  std::string o1, o2, o3;
  EXPECT_EQ(fly(sc + " --gains " + signed_set + " --gain-set-key " + station + ".public.json --out " + out, o1), 0) << o1;
  EXPECT_EQ(fly(sc + " --gains " + unsigned_set + " --gain-set-key " + station + ".public.json --out " + out + "2", o2), 1) << o2;
  EXPECT_NE(o2.find("the set is not signed"), std::string::npos) << o2;
  EXPECT_FALSE(std::filesystem::exists(out + "2/summary.json"));
  EXPECT_EQ(fly(sc + " --gains " + signed_set + " --out " + out + "3", o3), 2) << o3;
  EXPECT_NE(o3.find("say which gain sets this vehicle flies"), std::string::npos) << o3;
}

TEST(GainSetSignatures, AnExposedSecretKeyOrABrokenSetIsNotSigned) {
  const auto dir = testing::scratch("signing", "refusals");
  const std::string station = (dir / "station").string();
  ASSERT_EQ(run_command("gains keygen --out " + station).exit_code, 0);
  ::chmod((station + ".secret.json").c_str(), 0644);
  const auto exposed = run_command("gains sign " + testing::exported_gain_set("flight_test_2d") + " --key " + station + ".secret.json --out " +
                                   (dir / "x.json").string());
  EXPECT_EQ(exposed.exit_code, 1) << exposed.output;
  EXPECT_NE(exposed.output.find("readable or writable by group or others"), std::string::npos) << exposed.output;
  ::chmod((station + ".secret.json").c_str(), 0600);
  std::ofstream((dir / "broken.json").string()) << "{\"schema\": \"hfc.gain_set/2\"}";
  const auto broken = run_command("gains sign " + (dir / "broken.json").string() + " --key " + station + ".secret.json --out " + (dir / "y.json").string());
  EXPECT_EQ(broken.exit_code, 1) << broken.output;
  EXPECT_NE(broken.output.find("refused to sign"), std::string::npos) << broken.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "y.json"));
}

}  // namespace
}  // namespace hfc
