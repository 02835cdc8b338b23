// Tests of the key registry's shape (case/case_keys.h): each table defined in one place, in an
// order ResolvedToml can write, and enum defaults that are among their choices.
#include "case/case_keys.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

namespace nigori {
namespace {

using casekeys::KeyDef;

std::string Section(const KeyDef& d) { return (d.inBlock ? "[[" : "[") + d.table + "]"; }

// Each table's keys form one run of Keys() (one Add...Keys in case/keys/), the top level
// first and the [[...]] blocks last, as the resolved output needs: a key written after a
// table header belongs to that table.
TEST(CaseKeyRegistry, EachTableIsOneRunTopLevelFirstBlocksLast) {
    const auto& keys = casekeys::Keys();
    ASSERT_FALSE(keys.empty());
    EXPECT_TRUE(keys.front().table.empty());
    std::set<std::string> done;
    bool inBlocks = false;
    for (std::size_t k = 0; k < keys.size(); ++k) {
        const std::string section = Section(keys[k]);
        if (k > 0 && Section(keys[k - 1]) != section) {
            done.insert(Section(keys[k - 1]));
            EXPECT_FALSE(done.count(section))
                << keys[k].Path() << ": " << section << " is defined in more than one place";
            EXPECT_FALSE(keys[k].table.empty()) << keys[k].Path() << " after a table";
        }
        if (keys[k].inBlock) {
            inBlocks = true;
        } else {
            EXPECT_FALSE(inBlocks) << keys[k].Path() << " after a [[...]] block";
        }
    }
    // The blocks of Blocks() are the block tables of Keys().
    std::set<std::string> blockTables;
    for (const KeyDef& d : keys) {
        if (d.inBlock) blockTables.insert(d.table);
    }
    std::set<std::string> blocks;
    for (const casekeys::BlockDef& b : casekeys::Blocks()) blocks.insert(b.table);
    EXPECT_EQ(blockTables, blocks);
}

// A string key with choices writes one of them for a default case (with a slope tank, so that
// its keys are written too).
TEST(CaseKeyRegistry, ChoiceDefaultsAreChoices) {
    Case c;
    c.slopeTank.enabled = true;
    for (const KeyDef& d : casekeys::Keys()) {
        if (d.choices.empty() || d.inBlock) continue;
        EXPECT_EQ(std::set<std::string>(d.choices.begin(), d.choices.end()).size(),
                  d.choices.size())
            << d.Path() << ": a choice is listed twice";
        const auto value = d.get(c, 0);
        ASSERT_TRUE(value) << d.Path();
        const auto& text = std::get<std::string>(*value);
        EXPECT_NE(std::find(d.choices.begin(), d.choices.end(), text), d.choices.end())
            << d.Path() << " = \"" << text << "\"";
    }
}

}  // namespace
}  // namespace nigori
