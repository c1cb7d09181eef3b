// The fast reader of sample uploads against the general path (nlohmann's parse and
// sample_from_json): the same samples, value for value, for every upload it takes, and
// nullopt (the general path then answers) for every one it must not take.
#include "sample_upload.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "json/spec_json.hpp"

namespace shearflow {
namespace {

using nlohmann::json;

Sample planar_sample(std::uint64_t index, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Sample s;
  s.index = index;
  s.step = 500 * (index + 1);
  s.time = 20.0 * static_cast<double>(index + 1);
  s.bin_height = 72.7 / 26;
  for (int b = 0; b < 26; ++b) {
    s.v_x.push_back(0.364 * b / 26 + 1e-3 * unit(rng));
    s.v_y.push_back(1e-5 * unit(rng));
    s.dvy2.push_back(std::ldexp(1.0 + unit(rng), -17));
    s.dvy2_phase.push_back(std::ldexp(1.0 + unit(rng), -18));
    s.phi.push_back(0.9 + 0.01 * unit(rng));
  }
  s.shear_stress = 1.7e-3 * (1.0 + 0.1 * unit(rng));
  s.shear_stress_kinetic = 1e-6 * unit(rng);
  s.shear_stress_conservative = 1.6e-3 + 1e-4 * unit(rng);
  s.shear_stress_damping = -0.0;
  s.wall_stress_top = 1.7e-3;
  s.wall_stress_bottom = -1.7e-3;
  s.top_wall_displacement = 0.364 * s.time;
  s.strain = s.top_wall_displacement / 72.7;
  s.kinetic_energy = 1e-300 * unit(rng);  // subnormal neighbourhood
  s.potential_energy = 2e-6;
  s.contact_number = 3.9;
  return s;
}

// The general path's samples: what the route did before the fast reader.
std::vector<Sample> general(const std::string& body) {
  const json parsed = json::parse(body);
  std::vector<Sample> samples;
  for (const json& sample : parsed.at("samples")) samples.push_back(sample_from_json(sample));
  return samples;
}

void expect_same(const Sample& a, const Sample& b) {
  // The JSON of both, compared as text: every value to the bit (shortest round trip).
  EXPECT_EQ(sample_to_json(a).dump(), sample_to_json(b).dump());
}

TEST(SampleUpload, ReadsAWorkersUploadAsTheGeneralPathDoes) {
  std::mt19937_64 rng(3);
  json samples = json::array();
  for (std::uint64_t i = 0; i < 5; ++i) samples.push_back(sample_to_json(planar_sample(i, rng)));
  const std::string body = json{{"attempt", 2}, {"samples", samples}}.dump();
  const auto upload = read_sample_upload(body, 250);
  ASSERT_TRUE(upload);
  EXPECT_EQ(upload->attempt, 2);
  const std::vector<Sample> expected = general(body);
  ASSERT_EQ(upload->samples.size(), expected.size());
  ASSERT_EQ(upload->texts.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    expect_same(upload->samples[k], expected[k]);
    // The row text reads back as the same sample.
    expect_same(sample_from_json(json::parse(upload->texts[k])), expected[k]);
  }
}

TEST(SampleUpload, NumbersWrittenAnyWayReadToTheSameDoubles) {
  // Integers where doubles go, 17 significant digits, exponents, -0, subnormals,
  // whitespace: both parsers round each decimal to the nearest double.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  json base = sample_to_json(planar_sample(0, rng));
  for (int trial = 0; trial < 200; ++trial) {
    std::string text = "{\"attempt\" : 1, \"samples\" : [ {";
    bool first = true;
    for (auto& [key, value] : base.items()) {
      text += first ? "" : " ,\n";
      first = false;
      text += "\"" + key + "\": ";
      auto write = [&](double v, int k) {
        char buffer[64];
        const int style = (trial + k) % 4;
        if (style == 0) std::snprintf(buffer, sizeof buffer, "%.17g", v);
        if (style == 1) std::snprintf(buffer, sizeof buffer, "%.6e", v);
        if (style == 2) std::snprintf(buffer, sizeof buffer, "%.3f", v);
        if (style == 3) std::snprintf(buffer, sizeof buffer, "%.25g", v);
        text += buffer;
      };
      if (key == "index" || key == "step") {
        text += value.dump();
      } else if (value.is_array()) {
        text += "[";
        for (std::size_t k = 0; k < value.size(); ++k) {
          if (k) text += ",";
          write(value[k].get<double>() * (1.0 + 1e-9 * unit(rng)), static_cast<int>(k));
        }
        text += "]";
      } else if (key == "time") {
        text += std::to_string(20 * (trial + 1));  // an integer
      } else if (key == "shear_stress_damping") {
        text += "-0";
      } else if (key == "kinetic_energy") {
        text += "4.9e-324";
      } else {
        write(value.get<double>() * (1.0 + unit(rng)), trial);
      }
    }
    text += "} ] }";
    const auto upload = read_sample_upload(text, 250);
    ASSERT_TRUE(upload) << text;
    const std::vector<Sample> expected = general(text);
    expect_same(upload->samples[0], expected[0]);
    EXPECT_EQ(std::signbit(upload->samples[0].shear_stress_damping),
              std::signbit(expected[0].shear_stress_damping));
  }
}

TEST(SampleUpload, LeavesEveryOtherBodyToTheGeneralPath) {
  std::mt19937_64 rng(5);
  const json good = sample_to_json(planar_sample(0, rng));
  auto body = [](const json& sample) {
    return json{{"attempt", 1}, {"samples", json::array({sample})}}.dump();
  };
  auto with = [&](const std::string& key, const json& value) {
    json sample = good;
    sample[key] = value;
    return body(sample);
  };
  auto without = [&](const std::string& key) {
    json sample = good;
    sample.erase(key);
    return body(sample);
  };
  const std::string good_text = good.dump();
  const std::vector<std::string> refused = {
      "",
      "not json",
      "[]",
      "{\"samples\": []}",                                     // no attempt
      "{\"attempt\": 1}",                                      // no samples
      "{\"attempt\": 0, \"samples\": []}",                     // attempt < 1
      "{\"attempt\": 1.0, \"samples\": []}",                   // not an integer
      "{\"attempt\": \"1\", \"samples\": []}",                 // not a number
      "{\"attempt\": 9223372036854775808, \"samples\": []}",   // past int64
      "{\"attempt\": 1, \"samples\": {}}",                     // not a list
      "{\"attempt\": 1, \"samples\": [], \"worker\": \"w\"}",  // a key more
      "{\"attempt\": 1, \"attempt\": 2, \"samples\": []}",     // said twice (nlohmann: last)
      "{\"attempt\": 1, \"samples\": [1]}",                    // a sample not an object
      "{\"attempt\": 1, \"samples\": [" + good_text + "," + good_text + "," + good_text + "]}",
      with("index", -1),
      with("index", 1.0),
      with("step", "5"),
      with("time", true),  // nlohmann would read 1.0: the general path decides
      with("time", nullptr),
      with("v_x", json::array({1.0, "x"})),
      with("v_x", 0.5),
      with("tracers", json::array({1.0})),  // not a planar-shear key
      with("glass", json::object()),
      with("unknown", 1),
      without("v_x"),
      without("index"),
      without("contact_number"),
      "{\"attempt\": 1, \"samples\": [" + good_text.substr(0, good_text.size() - 1) +
          ",\"time\": 3}]}",                                 // a key twice
      "{\"attempt\": 1, \"samples\": [" + good_text + "]",   // cut short
      "{\"attempt\": 1, \"samples\": [{\"time\": 1e999}]}",  // out of range
  };
  for (const std::string& text : refused) {
    EXPECT_FALSE(read_sample_upload(text, 2)) << text.substr(0, 200);
  }
  // The optional keys may be left out; an empty list is an upload.
  EXPECT_TRUE(read_sample_upload(without("dvy2_phase"), 2));
  EXPECT_TRUE(read_sample_upload(without("transverse_current"), 2));
  EXPECT_TRUE(read_sample_upload("{\"samples\": [], \"attempt\": 3}", 2));
}

TEST(SampleUpload, ALargeUploadIsReadAsWell) {
  // Past the 1 MiB a connection thread's parser keeps: read by a parser of its own.
  std::mt19937_64 rng(13);
  json samples = json::array();
  for (std::uint64_t i = 0; i < 600; ++i) samples.push_back(sample_to_json(planar_sample(i, rng)));
  const std::string body = json{{"attempt", 1}, {"samples", samples}}.dump();
  ASSERT_GT(body.size(), std::size_t{1} << 20);
  const auto upload = read_sample_upload(body, 10000);
  ASSERT_TRUE(upload);
  const std::vector<Sample> expected = general(body);
  ASSERT_EQ(upload->samples.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); k += 97)
    expect_same(upload->samples[k], expected[k]);
  // And a small one after it, by the thread's own parser again.
  EXPECT_TRUE(read_sample_upload("{\"attempt\": 1, \"samples\": []}", 2));
}

TEST(SampleUpload, EveryKeyOfAPlanarSampleIsRead) {
  // A key that sample_to_json gains must be read here too, or every upload that has it
  // takes the slow path: a sample with every planar field set is taken.
  std::mt19937_64 rng(9);
  Sample s = planar_sample(3, rng);
  s.transverse_current = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6};
  s.shear_modulus = 0.07;
  const std::string body =
      json{{"attempt", 1}, {"samples", json::array({sample_to_json(s)})}}.dump();
  const auto upload = read_sample_upload(body, 1);
  ASSERT_TRUE(upload);
  expect_same(upload->samples[0], s);
}

}  // namespace
}  // namespace shearflow
