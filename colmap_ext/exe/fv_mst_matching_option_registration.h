// The command line of the retrieval + matching options: every field of
// FvMstMatchingOptions as --FvMstMatching.<field> (`colmap fv_mst_matcher`,
// `colmap salientgs`). The retrieval library keeps the struct plain; only the
// front-end links the option manager, as for the mapper's and the trainer's options.
#pragma once

namespace salientgs {

class OptionManager;
struct FvMstMatchingOptions;

// Registers every field of `options` as --FvMstMatching.<field>; the field's
// current value is the default. `options` must outlive the parse.
void RegisterFvMstMatchingOptions(OptionManager* om, FvMstMatchingOptions* options);

}  // namespace salientgs
