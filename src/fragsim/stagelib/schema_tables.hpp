// The artifact schemas declared by their schema functions (io/schema.hpp), as tables: the
// Markdown of docs/artifacts.md section 8 and the JSON the Python readers use
// (pipeline/pylib/artifact_schema.json), both printed by fragsim-schema.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fragsim/io/schema.hpp"

namespace fragsim::stagelib {

struct SchemaTable {
  std::string name;  ///< e.g. "fragsim.fit"
  std::int64_t version = 0;
  std::vector<io::schema::Field> fields;
};
/// Every schema declared by a schema function, in the order of docs/artifacts.md.
std::vector<SchemaTable> schema_tables();

/// The tables of one schema (datasets, then attributes), Markdown.
std::string schema_markdown(const SchemaTable& table);
/// Every schema as one JSON object {name: {version, datasets: [...], attributes: [...]}}.
std::string schema_json(const std::vector<SchemaTable>& tables);
/// `doc` with the text between each schema's markers (`<!-- fragsim-schema NAME begin -->` ...
/// `<!-- fragsim-schema NAME end -->`) replaced by its tables; fails naming a schema whose markers
/// are missing.
std::string regenerate_doc(const std::string& doc, const std::vector<SchemaTable>& tables);

}  // namespace fragsim::stagelib
