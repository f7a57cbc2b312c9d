// The `ferro coils --sequence` file: steps read as written, and every bad file refused with its
// name, line and column.

#include <string>

#include <gtest/gtest.h>

#include "ferro/app/current_sequence_csv.hpp"
#include "ferro/model/config_error.hpp"

namespace ferro::app {
namespace {

constexpr double kLimitA = 2.5;
const std::string kHeader = "t_s,i1_a,i2_a,i3_a,i4_a,i5_a\n";

TEST(CurrentSequenceCsvTest, RowsAreStepsAndTheLastRowEndsThem) {
  const hardware::CurrentSchedule s = parseCurrentSequence(
      kHeader + "0,1,0,0,0,0\n 1.5 , 0, -2.5, 0, 0, 0.25\r\n\n3,0,0,0,0,0\n", "steps.csv", kLimitA);
  ASSERT_EQ(s.steps().size(), 2u);
  EXPECT_DOUBLE_EQ(s.steps()[1].start_s, 1.5);
  EXPECT_DOUBLE_EQ(s.steps()[1].currents(1), -2.5);
  EXPECT_DOUBLE_EQ(s.steps()[1].currents(4), 0.25);
  EXPECT_DOUBLE_EQ(s.endS(), 3.0);
  EXPECT_EQ(s.at(3.0), Currents::Zero());
  // A first row after 0: zero until then.
  EXPECT_EQ(parseCurrentSequence(kHeader + "0.5,1,0,0,0,0\n1,0,0,0,0,0\n", "s", kLimitA).at(0.2), Currents::Zero());
}

TEST(CurrentSequenceCsvTest, BadFilesAreRefusedWithTheirLineAndColumn) {
  struct Case {
    std::string text;
    std::string message;
  };
  for (const Case& c :
       {Case{"t_s,i1_a,i2_a\n0,0,0\n", "steps.csv: line 1: expected the header t_s,i1_a,i2_a,i3_a,i4_a,i5_a"},
        Case{kHeader + "0,1,0,0,0\n1,0,0,0,0,0\n", "steps.csv: line 2: expected 6 fields, got 5"},
        Case{kHeader + "0,1,x,0,0,0\n1,0,0,0,0,0\n", "line 2: column 'i2_a': expected a finite number, got 'x'"},
        Case{kHeader + "0,1,inf,0,0,0\n1,0,0,0,0,0\n", "line 2: column 'i2_a': expected a finite number"},
        Case{kHeader + "0,0,0,0,-2.6,0\n1,0,0,0,0,0\n",
             "line 2: column 'i4_a': -2.6 A is beyond the rig's limit of 2.5 A"},
        Case{kHeader + "-1,0,0,0,0,0\n1,0,0,0,0,0\n", "line 2: column 't_s': expected a time >= 0"},
        Case{kHeader + "0,1,0,0,0,0\n0,0,0,0,0,0\n", "line 3: column 't_s': 0 s does not come after the row before"},
        Case{kHeader + "0,1,0,0,0,0\n1,1,0,0,0,0\n",
             "line 3: the last row ends the sequence, so its currents must be zero"},
        Case{kHeader + "0,0,0,0,0,0\n", "line 3: expected at least two rows"},
        Case{kHeader, "line 2: expected at least two rows"}}) {
    try {
      parseCurrentSequence(c.text, "steps.csv", kLimitA);
      ADD_FAILURE() << "accepted:\n" << c.text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(readCurrentSequence("/nonexistent/steps.csv", kLimitA), ConfigError);
}

}  // namespace
}  // namespace ferro::app
