// The tables of `rio10 compare` from hand-written summaries: bold on the best value of each
// column (ties too, at the printed precision), "--" for what a summary lacks, escaping.
#include "eval/scoring/compare_tables.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace rio10 {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

json Summary(double e_a, json median_dt, double e_f_015, double na) {
  return {{"metrics",
           {{"e_a_0.05m_5deg", e_a},
            {"median_dt_m", median_dt},
            {"median_dr_deg", 1.5},
            {"e_f_0.05", 0.25},
            {"e_f_0.15", e_f_015},
            {"na", na},
            {"outlier_a_0.5m_25deg", 0.125},
            {"outlier_f_0.5", 0.5}}},
          {"filters",
           {{{"name", "well-textured"}, {"frames", 3}, {"e_f_0.15", e_f_015}},
            {{"name", "texture-less"}, {"frames", 0}, {"e_f_0.15", nullptr}}}}};
}

TEST(CompareTables, BoldMarksTheBestOfEachColumnAndEveryTie) {
  const std::vector<MethodSummary> methods = {{"a", Summary(0.5, 0.031, 0.7, 0.1)},
                                              {"b", Summary(0.25, 0.0349, 0.9, 0.0)},
                                              {"c", Summary(0.1, nullptr, 0.9, 0.0)}};
  const ComparisonTable t = MetricsComparisonTable(methods);
  EXPECT_THAT(t.tex, HasSubstr("\\begin{tabular}{lccccccc}\n\\toprule\nMethod & Pose(0.05 m, "
                               "5 deg) & median (dt, dr) & DCRE(0.05) & DCRE(0.15) & N/A & "
                               "Outlier(0.5 m, 25 deg) & Outlier(0.5) \\\\\n\\midrule\n"));
  // e_a: a (higher); median dt: a and b tie at 0.03 (lower); c's is "--"; dr all tie at 1.50;
  // e_f(0.15): b and c (higher); N/A: b and c (lower); the rest tie everywhere.
  EXPECT_THAT(t.tex, HasSubstr("a & \\textbf{0.5000} & (\\textbf{0.03}, \\textbf{1.50}) & "
                               "\\textbf{0.2500} & 0.7000 & 0.1000 & \\textbf{0.1250} & "
                               "\\textbf{0.5000} \\\\\n"));
  EXPECT_THAT(t.tex, HasSubstr("b & 0.2500 & (\\textbf{0.03}, \\textbf{1.50}) & \\textbf{0.2500} & "
                               "\\textbf{0.9000} & \\textbf{0.0000} &"));
  EXPECT_THAT(t.tex, HasSubstr("c & 0.1000 & (--, \\textbf{1.50}) &"));
  EXPECT_THAT(t.tex, HasSubstr("\\bottomrule\n\\end{tabular}\n"));
  EXPECT_THAT(t.md, HasSubstr("| a | **0.5000** | (**0.03**, **1.50**) |"));
  // CSV: full precision, null as empty, keys in summary.json's (sorted) order.
  EXPECT_THAT(t.csv, HasSubstr("method,e_a_0.05m_5deg,e_f_0.05,e_f_0.15,median_dr_deg,median_dt_m,"
                               "na,outlier_a_0.5m_25deg,outlier_f_0.5\n"));
  EXPECT_THAT(t.csv, HasSubstr("\nb,0.25,0.25,0.9,1.5,0.0349,0.0,0.125,0.5\n"));
  EXPECT_THAT(t.csv, HasSubstr("\nc,0.1,0.25,0.9,1.5,,0.0,0.125,0.5\n"));
}

TEST(CompareTables, FiltersAreMethodsAgainstFilters) {
  const std::vector<MethodSummary> methods = {{"a", Summary(0.5, 0.03, 0.7, 0.1)},
                                              {"no stats", {{"metrics", json::object()}}},
                                              {"b", Summary(0.5, 0.03, 0.8, 0.1)}};
  const ComparisonTable t = FiltersComparisonTable(methods);
  EXPECT_THAT(t.tex, HasSubstr("Method & well-textured & texture-less \\\\\n"));
  EXPECT_THAT(t.tex, HasSubstr("a & 0.7000 & -- \\\\\nno stats & -- & -- \\\\\nb & "
                               "\\textbf{0.8000} & -- \\\\\n"));
  EXPECT_EQ(t.csv, "method,well-textured,texture-less\na,0.7,\nno stats,,\nb,0.8,\n");
}

TEST(CompareTables, NamesAreEscaped) {
  EXPECT_EQ(LatexEscape("a_b & 50% #1 {x} $y ~^\\"),
            "a\\_b \\& 50\\% \\#1 \\{x\\} \\$y \\textasciitilde{}\\textasciicircum{}"
            "\\textbackslash{}");
  const std::vector<MethodSummary> methods = {{"x|y, \"z\"", Summary(0.5, 0.03, 0.7, 0.1)}};
  EXPECT_THAT(MetricsComparisonTable(methods).md, HasSubstr("| x\\|y, \"z\" |"));
  EXPECT_THAT(MetricsComparisonTable(methods).csv, HasSubstr("\n\"x|y, \"\"z\"\"\",0.5,"));
}

}  // namespace
}  // namespace rio10
