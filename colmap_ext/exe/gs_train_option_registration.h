// The command line of the trainer's options: every field of GsTrainOptions as
// --GsTrain.<field> (`colmap gs_train`). The trainer libraries keep the struct
// plain; only the front-end links the option manager.
#pragma once

namespace salientgs {

class OptionManager;
struct GsTrainOptions;

// Registers every field of `options` as --GsTrain.<field>; the field's current
// value is the default. `options` must outlive the parse.
void RegisterGsTrainOptions(OptionManager* om, GsTrainOptions* options);

}  // namespace salientgs
