// The one CSV helper (app/csv.hpp) and the one way a metric is printed (app/metric_text.hpp).

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "ferro/app/csv.hpp"
#include "ferro/app/metric_text.hpp"

namespace ferro::app {
namespace {

using Fields = std::vector<std::string>;

TEST(CsvTest, ALineSplitsAtEveryCommaKeepingEmptyFields) {
  EXPECT_EQ(splitCsvLine("t_s,x_mm,status"), (Fields{"t_s", "x_mm", "status"}));
  EXPECT_EQ(splitCsvLine("1,,3"), (Fields{"1", "", "3"}));
  EXPECT_EQ(splitCsvLine("1,2,"), (Fields{"1", "2", ""}));  // a log row's empty last column
  EXPECT_EQ(splitCsvLine(",1"), (Fields{"", "1"}));
  EXPECT_EQ(splitCsvLine(" a , b"), (Fields{" a ", " b"}));  // no trimming: the reader decides
  EXPECT_EQ(splitCsvLine(""), Fields{});
}

TEST(CsvTest, AFieldIsQuotedOnlyWhenItMustBe) {
  EXPECT_EQ(csvQuoted("paper-circle"), "paper-circle");
  EXPECT_EQ(csvQuoted("stopped: a, b"), "\"stopped: a, b\"");
  EXPECT_EQ(csvQuoted("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csvQuoted("two\nlines"), "\"two lines\"");
  // What is written splits back into the same number of fields when nothing needed quoting.
  EXPECT_EQ(splitCsvLine(csvQuoted("a") + "," + csvQuoted("b")).size(), 2u);
}

TEST(MetricTextTest, FixedDecimalsWithTheUnitOrNotApplicable) {
  EXPECT_EQ(metricText(nlohmann::json(1.23456), 2, " ms"), "1.23 ms");
  EXPECT_EQ(metricText(nlohmann::json(3), 1), "3.0");
  EXPECT_EQ(metricText(nlohmann::json(nullptr), 2, " ms"), "n/a");
  EXPECT_EQ(metricText(nlohmann::json("x"), 2), "n/a");
}

}  // namespace
}  // namespace ferro::app
