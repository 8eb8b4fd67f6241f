# sage_icp OnnxSegmenter config (written by train.py)
model: model.onnx
height: 64
width: 2048
fov_up_deg: 3.0
fov_down_deg: -25.0
# per-channel normalisation of range x y z remission over valid pixels
mean: [13.595945, 0.035430, 0.599113, -1.453720, 0.291596]
std: [14.513021, 15.562723, 12.256108, 0.770297, 0.126079]
# class index -> SemanticKITTI id: car truck other-vehicle road parking sidewalk other-ground building fence other-structure vegetation trunk terrain pole traffic-sign other-object
learning_map_inv: [10, 18, 20, 40, 44, 48, 49, 50, 51, 52, 70, 71, 72, 80, 81, 99]
# SemanticKITTI id -> class index, for evaluation (ids not listed: ignored)
learning_map: {10: 0, 18: 1, 20: 2, 40: 3, 44: 4, 48: 5, 49: 6, 50: 7, 51: 8, 52: 9, 70: 10, 71: 11, 72: 12, 80: 13, 81: 14, 99: 15, 13: 2, 16: 2, 60: 3, 252: 0, 256: 2, 257: 2, 258: 1, 259: 2}
# back-projection: k nearest (in range) valid pixels of a window x window patch
knn_window: 5
knn_k: 5
knn_cutoff_m: 1.0
