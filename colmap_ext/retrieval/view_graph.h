// The weighted image graph of retrieval: nodes are images, an edge's weight is
// the Fisher-vector similarity of its two images. Connectivity and the maximum
// spanning tree use Boost.Graph.
#pragma once

#include <vector>

#include "colmap_ext/retrieval/fisher_vector.h"
#include "colmap_ext/retrieval/knn_index.h"

namespace salientgs {

struct SimilarityEdge {
  int image1 = 0;  // image1 < image2
  int image2 = 0;
  float similarity = 0.f;
};

// Undirected edges of a k-NN list: (i, j) appears once, with i < j, when either
// lists the other; sorted by (image1, image2).
std::vector<SimilarityEdge> SymmetrizeNeighbors(const std::vector<std::vector<Neighbor>>& neighbors);

// Connected component label per image (0-based, numbered by smallest member);
// returns the number of components.
int ConnectedComponents(int num_images, const std::vector<SimilarityEdge>& edges,
                        std::vector<int>* labels);

// A maximum spanning forest (Kruskal on negated weights): one tree per
// connected component, num_images - components edges, sorted by (image1, image2).
std::vector<SimilarityEdge> MaximumSpanningForest(int num_images,
                                                  const std::vector<SimilarityEdge>& edges);

// Edges that connect a disconnected graph, chosen as in Boruvka's algorithm:
// every component except the largest adds its most similar pair to an image
// outside it (exact inner products of `vectors`), repeated until one component
// remains. Returns the added edges (empty when already connected).
std::vector<SimilarityEdge> BridgeComponents(const FisherVectors& vectors,
                                             const std::vector<SimilarityEdge>& edges);

// Densifies a selection: every image, in index order, adds its up to
// `edges_per_image` most similar `candidates` that are not selected yet (ties:
// the smaller other image first). A pair already in `selected`, or added by an
// image before, is skipped and does not count, so the image takes its next
// candidate; an image with too few candidates adds fewer. Returns the added
// edges, sorted by (image1, image2).
std::vector<SimilarityEdge> StrongestExtraEdgesPerImage(int num_images,
                                                        const std::vector<SimilarityEdge>& candidates,
                                                        const std::vector<SimilarityEdge>& selected,
                                                        int edges_per_image);

}  // namespace salientgs
