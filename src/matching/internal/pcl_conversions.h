// Conversions between matching's plain clouds and PCL clouds.
//
// Internal: included only by the PCL translation units of src/matching
// (preprocess, keypoints, descriptors, nearest_neighbors, scan_io), never by a
// public header, so no other module compiles PCL.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <vector>

#include "matching/types.h"

namespace cmap::matching::internal {

inline pcl::PointCloud<pcl::PointXYZ>::Ptr ToPclXyz(const std::vector<Eigen::Vector3f>& points) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    (*cloud)[i].getVector3fMap() = points[i];
  }
  return cloud;
}

inline pcl::PointCloud<pcl::PointXYZRGB>::Ptr ToPclXyzRgb(
    const std::vector<Eigen::Vector3f>& points, const std::vector<Rgb>& colors) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  cloud->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    pcl::PointXYZRGB& p = (*cloud)[i];
    p.getVector3fMap() = points[i];
    p.r = colors[i].r;
    p.g = colors[i].g;
    p.b = colors[i].b;
  }
  return cloud;
}

inline pcl::PointCloud<pcl::Normal>::Ptr ToPclNormals(const std::vector<Eigen::Vector3f>& normals) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::Normal>>();
  cloud->resize(normals.size());
  for (std::size_t i = 0; i < normals.size(); ++i) {
    (*cloud)[i].getNormalVector3fMap() = normals[i];
  }
  return cloud;
}

}  // namespace cmap::matching::internal
